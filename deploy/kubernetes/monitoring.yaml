# /metrics needs the operator's bearer token (photonmapd --metrics-token-file):
# global counters are no tenant's business. The token lives in this Secret;
# photonmapd reads it from the mounted file and Prometheus sends it with
# each scrape. Replace the placeholder before deploying:
#   kubectl create secret generic photonmap-metrics --from-literal=token="$(openssl rand -hex 32)"
apiVersion: v1
kind: Secret
metadata:
  name: photonmap-metrics
  labels:
    app.kubernetes.io/name: photonmapd
type: Opaque
stringData:
  token: replace-me-with-a-random-token-of-32-bytes
---
# The Prometheus scrape job for the photonmapd pods (add it to Prometheus's
# scrape_configs, and mount the Secret above into the Prometheus pod at
# /etc/prometheus/secrets/photonmap-metrics). It keeps the pods annotated
# prometheus.io/scrape and sends the token as Authorization: Bearer.
apiVersion: v1
kind: ConfigMap
metadata:
  name: photonmapd-scrape
  labels:
    app.kubernetes.io/name: photonmapd
data:
  photonmapd-scrape.yaml: |
    - job_name: photonmapd
      metrics_path: /metrics
      authorization:
        type: Bearer
        credentials_file: /etc/prometheus/secrets/photonmap-metrics/token
      kubernetes_sd_configs:
        - role: pod
      relabel_configs:
        - source_labels: [__meta_kubernetes_pod_label_app_kubernetes_io_name]
          regex: photonmapd
          action: keep
        - source_labels: [__meta_kubernetes_pod_annotation_prometheus_io_scrape]
          regex: "true"
          action: keep
        - source_labels: [__address__, __meta_kubernetes_pod_annotation_prometheus_io_port]
          regex: ([^:]+)(?::\d+)?;(\d+)
          replacement: $1:$2
          target_label: __address__
        - source_labels: [__meta_kubernetes_namespace]
          target_label: namespace
        - source_labels: [__meta_kubernetes_pod_name]
          target_label: pod
