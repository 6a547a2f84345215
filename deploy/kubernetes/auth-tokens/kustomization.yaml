# Bearer tokens for the photonmapd pods, which listen on 0.0.0.0: without
# --auth-tokens anyone who reaches a pod can upload, render and delete every
# scene. Add this component to an overlay that also makes the Secret
# photonmapd-tokens with the key tokens.txt (lines "TOKEN TENANT", as for
# --auth-tokens), e.g.
#   components: [../photonmap/deploy/kubernetes/auth-tokens]
#   secretGenerator: [{name: photonmapd-tokens, files: [tokens.txt]}]
# /healthz needs no token, so the probes and the router's checks are unchanged.
apiVersion: kustomize.config.k8s.io/v1alpha1
kind: Component
patches:
  - target:
      kind: StatefulSet
      name: photonmapd
    patch: |-
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: --auth-tokens=/etc/photonmapd/tokens/tokens.txt
      - op: add
        path: /spec/template/spec/containers/0/volumeMounts/-
        value: {name: auth-tokens, mountPath: /etc/photonmapd/tokens, readOnly: true}
      - op: add
        path: /spec/template/spec/volumes/-
        value: {name: auth-tokens, secret: {secretName: photonmapd-tokens, defaultMode: 0440}}
