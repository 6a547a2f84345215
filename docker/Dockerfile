# photonmap on Debian 12: the same install script as CI and the README.
FROM debian:12
WORKDIR /src/photonmap
COPY . .
RUN ./scripts/setup.sh && cmake --install build --prefix /usr/local
EXPOSE 8080
CMD ["photonmapd", "--host", "0.0.0.0", "--port", "8080", "--data-dir", "/var/lib/photonmap"]
