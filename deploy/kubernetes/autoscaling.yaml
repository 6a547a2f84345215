# Scale photonmapd on render-queue depth: the per-pod gauge
# photonmap_render_queue_waiting from /metrics, exposed to the HPA as a
# custom Pods metric by prometheus-adapter (rule: seriesQuery
# 'photonmap_render_queue_waiting{namespace!="",pod!=""}', metricsQuery
# 'avg_over_time(<<.Series>>{<<.LabelMatchers>>}[1m])'). Without an adapter
# the HPA reports the metric missing and keeps the replica count.
# maxReplicas matches the router's eight server slots.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: photonmapd
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: StatefulSet
    name: photonmapd
  minReplicas: 3
  maxReplicas: 8
  metrics:
    - type: Pods
      pods:
        metric:
          name: photonmap_render_queue_waiting
        target:
          type: AverageValue
          # Two frames waiting per replica: at ~4 frames/s per 2-core replica
          # at 256² that is ~0.5 s of queue (docs/performance.md).
          averageValue: "2"
  behavior:
    scaleUp:
      stabilizationWindowSeconds: 30
      policies:
        - type: Pods
          value: 1
          periodSeconds: 60
    scaleDown:
      # Every scale-down moves ~1/N of the scenes, which the next owner
      # rebuilds: be slow to do it.
      stabilizationWindowSeconds: 600
      policies:
        - type: Pods
          value: 1
          periodSeconds: 300
