# The router: the HAProxy of deploy/haproxy as a Deployment with its
# configuration in a ConfigMap. Two router pods hash alike (same ring from the
# same server list), so either may take a request.
apiVersion: v1
kind: ConfigMap
metadata:
  name: photonmap-router
  labels:
    app.kubernetes.io/name: photonmap-router
data:
  haproxy.cfg: |
    # deploy/haproxy/haproxy.cfg for Kubernetes (kept in step with it by
    # deploy/kubernetes/validate): the replicas are the StatefulSet's pods by name.
    # HAProxy 2.6 (Debian 12) in front of photonmapd replicas sharing one data
    # directory. Each scene's requests go to one replica (its "owner"), chosen by
    # consistent hashing of the path's scene segment, so its photon maps are built
    # and cached once. The loopback layout below (proxy :8080, replicas :8081-8083)
    # is what deploy/haproxy/run-local.sh starts and what tests/scaleout uses
    # (with its own ports); deploy/kubernetes/router.yaml carries the same
    # settings with the replicas found through DNS.

    global
        maxconn 4096
        # Runtime API: `echo "show servers state" | socat stdio unix:...` to inspect.
        stats socket "${PM_HAPROXY_SOCKET}" mode 600 level admin

    resolvers kube
        parse-resolv-conf
        hold valid 5s
        hold nx 2s

    defaults
        mode http
        timeout connect 2s
        timeout client 130s
        # Longer than photonmapd's --request-timeout (120 s): a slow frame is the
        # service's to time out (503 + Retry-After), not the proxy's.
        timeout server 130s
        timeout http-request 10s
        option http-keep-alive
        # Retries: a replica that is down, dies mid-request (SIGKILL: the
        # connection closes with no response) is retried, and `redispatch` sends
        # the retry to the next replica on the hash ring instead of the same one.
        # Not 503: photonmapd's 503 "not_ready" means the owner is still building
        # the maps, and retrying elsewhere would build them twice. Bodies up to bufsize (16 KiB)
        # are kept for the retry; bigger uploads get the 502/503 to retry themselves.
        retries 3
        option redispatch 1
        retry-on conn-failure empty-response response-timeout

    frontend photonmap
        bind "${PM_HAPROXY_BIND}"
        default_backend photonmapd

    backend photonmapd
        # /v1/scenes/<id>/frame, /v1/scenes/<id>/paths/<pid>/frames/<n>: the
        # first three path levels "/v1/scenes/<id>" are the key.
        balance uri depth 3
        hash-type consistent
        # Bounded load: no replica gets more than 125% of the mean number of
        # active connections; past that a scene's requests spill to the next
        # replica on the ring (which then builds the maps too). This is what keeps
        # one hot scene from melting one replica.
        hash-balance-factor 125
        option httpchk GET /healthz
        # 200 = ok or degraded (frames still work); 503 = draining after SIGTERM.
        http-check expect status 200
        # (No on-marked-down shutdown-sessions: a draining replica finishes its frames.)
        # weight 100: HAProxy puts 16 x weight points per server on the ring; the
        # default 16 leave shares uneven (3 -> 4 replicas moved 30% of scenes in
        # our measurement instead of 25%).
        default-server inter 500ms fall 2 rise 2 weight 100
        # Which replica answered, for clients and the scale-out tests.
        http-response set-header X-Photonmap-Replica %[srv_name]
        # Eight slots, one per StatefulSet ordinal (the HPA's maxReplicas): a pod
        # that does not exist yet does not resolve and stays DOWN, off the ring.
        server pm0 photonmapd-0.photonmapd.${POD_NAMESPACE}.svc.cluster.local:8080 check resolvers kube init-addr none
        server pm1 photonmapd-1.photonmapd.${POD_NAMESPACE}.svc.cluster.local:8080 check resolvers kube init-addr none
        server pm2 photonmapd-2.photonmapd.${POD_NAMESPACE}.svc.cluster.local:8080 check resolvers kube init-addr none
        server pm3 photonmapd-3.photonmapd.${POD_NAMESPACE}.svc.cluster.local:8080 check resolvers kube init-addr none
        server pm4 photonmapd-4.photonmapd.${POD_NAMESPACE}.svc.cluster.local:8080 check resolvers kube init-addr none
        server pm5 photonmapd-5.photonmapd.${POD_NAMESPACE}.svc.cluster.local:8080 check resolvers kube init-addr none
        server pm6 photonmapd-6.photonmapd.${POD_NAMESPACE}.svc.cluster.local:8080 check resolvers kube init-addr none
        server pm7 photonmapd-7.photonmapd.${POD_NAMESPACE}.svc.cluster.local:8080 check resolvers kube init-addr none
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: photonmap-router
  labels:
    app.kubernetes.io/name: photonmap-router
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: photonmap-router
  template:
    metadata:
      labels:
        app.kubernetes.io/name: photonmap-router
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 99
      containers:
        - name: haproxy
          image: haproxy:2.6
          args: ["haproxy", "-W", "-db", "-f", "/usr/local/etc/haproxy/haproxy.cfg"]
          env:
            - name: PM_HAPROXY_BIND
              value: ":8080"
            - name: PM_HAPROXY_SOCKET
              value: /tmp/haproxy.sock
            - name: POD_NAMESPACE
              valueFrom:
                fieldRef:
                  fieldPath: metadata.namespace
          ports:
            - name: http
              containerPort: 8080
          resources:
            requests:
              cpu: 250m
              memory: 128Mi
            limits:
              memory: 256Mi
          readinessProbe:
            tcpSocket:
              port: http
            periodSeconds: 5
          livenessProbe:
            tcpSocket:
              port: http
            periodSeconds: 10
          volumeMounts:
            - name: config
              mountPath: /usr/local/etc/haproxy
              readOnly: true
      volumes:
        - name: config
          configMap:
            name: photonmap-router
---
apiVersion: v1
kind: Service
metadata:
  name: photonmap
  labels:
    app.kubernetes.io/name: photonmap-router
spec:
  selector:
    app.kubernetes.io/name: photonmap-router
  ports:
    - name: http
      port: 80
      targetPort: http
---
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: photonmap-router
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: photonmap-router
