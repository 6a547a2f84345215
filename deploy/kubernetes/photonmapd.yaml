# photonmapd replicas. A StatefulSet for stable names (photonmapd-0,
# photonmapd-1, ...): the router lists them by name, so the hash ring keeps
# each replica's place when pods restart or the set grows, and adding
# replica N+1 moves only about 1/(N+1) of the scenes. All replicas mount the
# same ReadWriteMany claim (a plain volume, not volumeClaimTemplates).
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: photonmapd
  labels:
    app.kubernetes.io/name: photonmapd
spec:
  serviceName: photonmapd
  replicas: 3
  # Pods are independent (the store is shared): start and stop them in parallel.
  podManagementPolicy: Parallel
  selector:
    matchLabels:
      app.kubernetes.io/name: photonmapd
  template:
    metadata:
      labels:
        app.kubernetes.io/name: photonmapd
      annotations:
        # Scraped by the job in monitoring.yaml, which sends the operator's
        # token: /metrics answers 401/403 without it (--metrics-token-file).
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      # Longer than the drain (25 s) plus the preStop pause (5 s).
      terminationGracePeriodSeconds: 40
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      containers:
        - name: photonmapd
          image: photonmap/photonmapd:latest   # docker/Dockerfile
          args:
            - --host=0.0.0.0
            - --port=8080
            - --data-dir=/var/lib/photonmap
            # Memory: the cache budget plus what frames in flight hold
            # (docs/scale-out.md, measured on the Cornell box: 15.8 MB per scene
            # at quality=preview, 53 MB at default; ~84 bytes per pixel of a
            # frame rendering: 2 x 2048² frames ~ 0.7 GB). 1.5 GiB of cache
            # holds ~29 default-quality Cornell-sized scenes.
            - --cache-bytes=1536M
            - --render-threads=2
            - --queue-length=16
            # The router hashes uploads all alike; the scene's owner builds.
            - --no-build-on-upload
            - --drain-seconds=25
            # The operator's token for /metrics (the Secret in monitoring.yaml).
            - --metrics-token-file=/etc/photonmap/metrics/token
            - --quiet
          ports:
            - name: http
              containerPort: 8080
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
            limits:
              # No CPU limit: rendering is CPU-bound and throttling only adds latency.
              memory: 3Gi
          readinessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 2
            failureThreshold: 1
            timeoutSeconds: 2
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            initialDelaySeconds: 5
            periodSeconds: 10
            # During the drain /healthz answers 503: liveness must outlast it.
            failureThreshold: 6
            timeoutSeconds: 5
          lifecycle:
            preStop:
              # Give endpoints and the router a moment to see the pod going
              # before SIGTERM starts the drain (which also answers 503).
              exec:
                command: ["sleep", "5"]
          volumeMounts:
            - name: data
              mountPath: /var/lib/photonmap
            - name: metrics-token
              mountPath: /etc/photonmap/metrics
              readOnly: true
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: photonmap-data
        - name: metrics-token
          secret:
            secretName: photonmap-metrics
            defaultMode: 0440
---
# Headless: stable DNS names photonmapd-N.photonmapd.<namespace>.svc for the router.
apiVersion: v1
kind: Service
metadata:
  name: photonmapd
  labels:
    app.kubernetes.io/name: photonmapd
spec:
  clusterIP: None
  # The router finds pods that are starting or draining too and checks them itself.
  publishNotReadyAddresses: true
  selector:
    app.kubernetes.io/name: photonmapd
  ports:
    - name: http
      port: 8080
      targetPort: http
---
# At most one replica away for voluntary disruptions (node drains, upgrades):
# its scenes move to the next replica on the ring, which rebuilds them.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: photonmapd
spec:
  maxUnavailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: photonmapd
