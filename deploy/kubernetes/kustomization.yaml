# The manifests as one kustomize base: `kubectl apply -k deploy/kubernetes`
# applies them as shipped; an overlay of your own sets the image, the
# namespace and the tokens without editing them (docs/deploy.md#kubernetes):
#   resources: [../photonmap/deploy/kubernetes]
#   components: [../photonmap/deploy/kubernetes/auth-tokens]
#   namespace: render
#   images: [{name: photonmap/photonmapd, newName: registry.example.com/photonmapd, newTag: "0.1.0"}]
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - data-volume.yaml
  - monitoring.yaml
  - photonmapd.yaml
  - router.yaml
  - autoscaling.yaml
# The name photonmapd.yaml uses; an overlay's `images` entry with this name
# replaces it (kustomize edit set image photonmap/photonmapd=REGISTRY/photonmapd:TAG).
images:
  - name: photonmap/photonmapd
    newTag: latest
