# Scale photonmapd on the work queued, not on queue length (one queued
# frame can cost 10 000x another): the per-pod gauge
# photonmap_queued_work_seconds from /metrics, the cost model's predicted
# seconds of the builds and frames queued and running, exposed to the HPA as
# a custom Pods metric by prometheus-adapter (rule: seriesQuery
# 'photonmap_queued_work_seconds{namespace!="",pod!=""}', metricsQuery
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
          name: photonmap_queued_work_seconds
        target:
          type: AverageValue
          # 30 predicted seconds of work per replica: a 2-core replica
          # drains it in about 30 s, and fair queuing keeps a light
          # tenant's wait near one frame slice meanwhile (docs/cost-model.md).
          averageValue: "30"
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
