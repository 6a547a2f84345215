# The shared data directory: every replica mounts the same ReadWriteMany
# volume (NFS, CephFS, EFS, Azure Files...). Scenes are small (the upload as
# sent plus its JSON); photon maps are never written, each owner rebuilds
# them deterministically, so this volume sees little traffic.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: photonmap-data
  labels:
    app.kubernetes.io/name: photonmapd
spec:
  accessModes: ["ReadWriteMany"]
  # storageClassName: nfs-client   # a class that offers ReadWriteMany
  resources:
    requests:
      storage: 20Gi
