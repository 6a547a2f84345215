// kustomization.yaml and the auth-tokens component: the base lists every
// manifest and names photonmapd.yaml's image; an overlay's namespace and image
// (kustomize's namespace and image transforms, done here the way kustomize
// does them) reach every object and only the photonmapd container. With
// kubectl on PATH, `kubectl kustomize` renders the same overlays, its output
// must decode strictly and equal this rendering, and the auth-tokens
// component must hand photonmapd a token file from the overlay's Secret.
package validate

import (
	"bytes"
	"context"
	"encoding/json"
	"os"
	"os/exec"
	"path/filepath"
	"sort"
	"strings"
	"testing"
	"time"

	appsv1 "k8s.io/api/apps/v1"
	corev1 "k8s.io/api/core/v1"
	metav1 "k8s.io/apimachinery/pkg/apis/meta/v1"
	"sigs.k8s.io/yaml"
)

type kustomizeImage struct {
	Name    string `json:"name"`
	NewName string `json:"newName,omitempty"`
	NewTag  string `json:"newTag,omitempty"`
	Digest  string `json:"digest,omitempty"`
}

type kustomizePatch struct {
	Target map[string]string `json:"target"`
	Patch  string            `json:"patch"`
}

// The fields these files use; an unknown one fails the strict decoding.
type kustomization struct {
	APIVersion string           `json:"apiVersion"`
	Kind       string           `json:"kind"`
	Namespace  string           `json:"namespace,omitempty"`
	Resources  []string         `json:"resources,omitempty"`
	Images     []kustomizeImage `json:"images,omitempty"`
	Patches    []kustomizePatch `json:"patches,omitempty"`
}

func readKustomization(t *testing.T, path string) kustomization {
	t.Helper()
	raw, err := os.ReadFile(path)
	if err != nil {
		t.Fatal(err)
	}
	js, err := yaml.YAMLToJSONStrict(raw)
	if err != nil {
		t.Fatalf("%s: %v", path, err)
	}
	var k kustomization
	dec := json.NewDecoder(bytes.NewReader(js))
	dec.DisallowUnknownFields()
	if err := dec.Decode(&k); err != nil {
		t.Fatalf("%s: %v", path, err)
	}
	return k
}

// An image reference's name, without its tag or digest (a registry's
// host:port keeps its colon: the tag is after the last slash).
func imageName(ref string) string {
	if i := strings.Index(ref, "@"); i >= 0 {
		ref = ref[:i]
	}
	if i := strings.LastIndex(ref, ":"); i > strings.LastIndex(ref, "/") {
		ref = ref[:i]
	}
	return ref
}

// kustomize's image transform: a rule whose name is the reference's name
// replaces the name, the tag or the digest it gives.
func applyImage(ref string, rules []kustomizeImage) string {
	for _, r := range rules {
		name := imageName(ref)
		if r.Name != name {
			continue
		}
		suffix := strings.TrimPrefix(ref, name)
		if r.NewName != "" {
			name = r.NewName
		}
		if r.NewTag != "" {
			suffix = ":" + r.NewTag
		}
		if r.Digest != "" {
			suffix = "@" + r.Digest
		}
		ref = name + suffix
	}
	return ref
}

func podSpec(obj interface{}) *corev1.PodSpec {
	switch o := obj.(type) {
	case *appsv1.StatefulSet:
		return &o.Spec.Template.Spec
	case *appsv1.Deployment:
		return &o.Spec.Template.Spec
	}
	return nil
}

// The base as kustomize builds it, then an overlay's namespace and images.
// Every kind here is namespaced, so the namespace goes on every object.
func render(t *testing.T, namespace string, images []kustomizeImage) []doc {
	t.Helper()
	base := readKustomization(t, "../kustomization.yaml")
	var docs []doc
	for _, r := range base.Resources {
		raw, err := os.ReadFile(filepath.Join("..", r))
		if err != nil {
			t.Fatal(err)
		}
		docs = append(docs, decodeDocs(t, r, raw)...)
	}
	for _, d := range docs {
		if namespace != "" {
			d.obj.(metav1.Object).SetNamespace(namespace)
		}
		if spec := podSpec(d.obj); spec != nil {
			for i := range spec.Containers {
				c := &spec.Containers[i]
				c.Image = applyImage(applyImage(c.Image, base.Images), images)
			}
		}
	}
	return docs
}

func TestKustomizationListsEveryManifest(t *testing.T) {
	base := readKustomization(t, "../kustomization.yaml")
	if base.APIVersion != "kustomize.config.k8s.io/v1beta1" || base.Kind != "Kustomization" {
		t.Errorf("kustomization.yaml is %s %s", base.APIVersion, base.Kind)
	}
	var want []string
	for _, f := range manifestFiles(t) {
		want = append(want, filepath.Base(f))
	}
	got := append([]string(nil), base.Resources...)
	sort.Strings(want)
	sort.Strings(got)
	if strings.Join(got, " ") != strings.Join(want, " ") {
		t.Errorf("kustomization.yaml resources %v, manifests %v: `kubectl apply -k` would miss or invent some", got, want)
	}
	if base.Namespace != "" {
		t.Errorf("the base sets namespace %q: that is the overlay's choice", base.Namespace)
	}
	ss := find[appsv1.StatefulSet](loadAll(t), "photonmapd")
	if ss == nil {
		t.Fatal("no StatefulSet photonmapd")
	}
	image := imageName(ss.Spec.Template.Spec.Containers[0].Image)
	named := false
	for _, im := range base.Images {
		named = named || im.Name == image
	}
	if !named {
		t.Errorf("kustomization.yaml images %v do not name photonmapd's image %q", base.Images, image)
	}
}

func TestImageTransform(t *testing.T) {
	for _, c := range []struct{ ref, want string }{
		{"photonmap/photonmapd:latest", "registry.example.com:5000/pm/photonmapd:0.1.0"},
		{"photonmap/photonmapd", "registry.example.com:5000/pm/photonmapd:0.1.0"},
		{"photonmap/photonmapd@sha256:00", "registry.example.com:5000/pm/photonmapd:0.1.0"},
		{"haproxy:2.6", "haproxy:2.6"},
		{"photonmap/photonmapd-other:1", "photonmap/photonmapd-other:1"},
	} {
		got := applyImage(c.ref, []kustomizeImage{{Name: "photonmap/photonmapd",
			NewName: "registry.example.com:5000/pm/photonmapd", NewTag: "0.1.0"}})
		if got != c.want {
			t.Errorf("%s -> %s, want %s", c.ref, got, c.want)
		}
	}
	if got := applyImage("registry.example.com:5000/pm/photonmapd:1", []kustomizeImage{
		{Name: "registry.example.com:5000/pm/photonmapd", Digest: "sha256:ab"}}); got != "registry.example.com:5000/pm/photonmapd@sha256:ab" {
		t.Errorf("digest: %s", got)
	}
}

var overlayImages = []kustomizeImage{{Name: "photonmap/photonmapd", NewName: "registry.example.com/photonmapd", NewTag: "0.1.0"}}

func TestOverlaySetsImageAndNamespace(t *testing.T) {
	docs := render(t, "render", overlayImages)
	for _, d := range docs {
		if ns := d.obj.(metav1.Object).GetNamespace(); ns != "render" {
			t.Errorf("%s %s: namespace %q", d.kind, d.obj.(metav1.Object).GetName(), ns)
		}
	}
	ss := find[appsv1.StatefulSet](docs, "photonmapd")
	if got := ss.Spec.Template.Spec.Containers[0].Image; got != "registry.example.com/photonmapd:0.1.0" {
		t.Errorf("photonmapd image %s", got)
	}
	router := find[appsv1.Deployment](docs, "photonmap-router")
	if router == nil || router.Spec.Template.Spec.Containers[0].Image != "haproxy:2.6" {
		t.Error("the router's image changed with photonmapd's")
	}
	if got := find[appsv1.StatefulSet](render(t, "", nil), "photonmapd").Spec.Template.Spec.Containers[0].Image; got != "photonmap/photonmapd:latest" {
		t.Errorf("the base alone renders photonmapd's image as %s", got)
	}
}

// `kubectl kustomize` of an overlay written to a temporary directory, which
// names the base and the component by relative paths (kustomize refuses
// absolute ones), decoded strictly.
func kubectlKustomize(t *testing.T, overlay string, files map[string]string) []doc {
	t.Helper()
	kubectl, err := exec.LookPath("kubectl")
	if err != nil {
		t.Skip("kubectl not installed: the overlay is rendered by this test's own transforms only")
	}
	dir := t.TempDir()
	here, err := filepath.Abs("..")
	if err != nil {
		t.Fatal(err)
	}
	rel, err := filepath.Rel(dir, here)
	if err != nil {
		t.Fatal(err)
	}
	files["kustomization.yaml"] = strings.ReplaceAll(overlay, "BASE", filepath.ToSlash(rel))
	for name, text := range files {
		if err := os.WriteFile(filepath.Join(dir, name), []byte(text), 0o600); err != nil {
			t.Fatal(err)
		}
	}
	ctx, cancel := context.WithTimeout(context.Background(), 60*time.Second)
	defer cancel()
	var stderr bytes.Buffer
	cmd := exec.CommandContext(ctx, kubectl, "kustomize", dir)
	cmd.Stderr = &stderr
	out, err := cmd.Output()
	if err != nil {
		t.Fatalf("kubectl kustomize: %v\n%s", err, stderr.String())
	}
	return decodeDocs(t, "kubectl kustomize", out)
}

func byKindAndName(t *testing.T, docs []doc) map[string]string {
	t.Helper()
	out := map[string]string{}
	for _, d := range docs {
		js, err := json.Marshal(d.obj)
		if err != nil {
			t.Fatal(err)
		}
		out[d.kind+"/"+d.obj.(metav1.Object).GetName()] = string(js)
	}
	return out
}

func TestKubectlKustomizeMatchesTheTransforms(t *testing.T) {
	got := byKindAndName(t, kubectlKustomize(t, `
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: render
resources: [BASE]
images: [{name: photonmap/photonmapd, newName: registry.example.com/photonmapd, newTag: "0.1.0"}]
`, map[string]string{}))
	want := byKindAndName(t, render(t, "render", overlayImages))
	for key, w := range want {
		if g, ok := got[key]; !ok {
			t.Errorf("kubectl kustomize has no %s", key)
		} else if g != w {
			t.Errorf("%s differs:\nkubectl kustomize %s\nthis test        %s", key, g, w)
		}
	}
	for key := range got {
		if _, ok := want[key]; !ok {
			t.Errorf("kubectl kustomize adds %s", key)
		}
	}
}

func TestAuthTokensComponentMountsTheOverlaysSecret(t *testing.T) {
	component := readKustomization(t, "../auth-tokens/kustomization.yaml")
	if component.Kind != "Component" || len(component.Patches) != 1 {
		t.Fatalf("auth-tokens/kustomization.yaml: %s with %d patches", component.Kind, len(component.Patches))
	}
	docs := kubectlKustomize(t, `
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: render
resources: [BASE]
components: [BASE/auth-tokens]
secretGenerator: [{name: photonmapd-tokens, files: [tokens.txt]}]
`, map[string]string{"tokens.txt": "token-for-the-test-0123456789 alpha\n"})
	ss := find[appsv1.StatefulSet](docs, "photonmapd")
	if ss == nil {
		t.Fatal("no StatefulSet photonmapd")
	}
	spec := ss.Spec.Template.Spec
	c := spec.Containers[0]
	file := flagValue(c.Args, "--auth-tokens")
	if file == "" || !hasArg(c.Args, "--host=0.0.0.0") {
		t.Fatalf("args %v: want --host=0.0.0.0 with --auth-tokens", c.Args)
	}
	var mount *corev1.VolumeMount
	for i, m := range c.VolumeMounts {
		if strings.HasPrefix(file, m.MountPath+"/") {
			mount = &c.VolumeMounts[i]
		}
	}
	if mount == nil || !mount.ReadOnly {
		t.Fatalf("--auth-tokens=%s is not in a read-only mount (%v)", file, c.VolumeMounts)
	}
	secretName := ""
	for _, v := range spec.Volumes {
		if v.Name == mount.Name && v.Secret != nil {
			secretName = v.Secret.SecretName
		}
	}
	// The generator's name has a content hash; kustomize rewrites the reference to it.
	secret := find[corev1.Secret](docs, secretName)
	if secret == nil || !strings.HasPrefix(secretName, "photonmapd-tokens-") {
		t.Fatalf("volume %s names Secret %q, not the overlay's generated photonmapd-tokens", mount.Name, secretName)
	}
	key := strings.TrimPrefix(file, mount.MountPath+"/")
	if !strings.HasPrefix(string(secret.Data[key]), "token-for-the-test-") {
		t.Errorf("Secret %s has no key %q with the tokens file (keys: %v)", secretName, key, secret.Data)
	}
	// The rest is the base's: the metrics token is still mounted.
	if flagValue(c.Args, "--metrics-token-file") == "" || len(c.VolumeMounts) < 3 {
		t.Errorf("the component dropped the base's arguments or mounts: %v %v", c.Args, c.VolumeMounts)
	}
}
