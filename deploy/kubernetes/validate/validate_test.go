// Decodes every document of deploy/kubernetes/*.yaml strictly into the
// Kubernetes API types (k8s.io/api at one release): an unknown or misspelt
// field, a wrong type or an unknown kind fails. Then checks what the types
// cannot: probes on /healthz, the shared volume, the drain fitting the grace
// period, the HPA and PDB aiming at the StatefulSet, and the router's
// haproxy.cfg carrying deploy/haproxy/haproxy.cfg's routing settings (and,
// with haproxy installed, passing `haproxy -c`).
package validate

import (
	"bytes"
	"encoding/json"
	"fmt"
	"os"
	"os/exec"
	"path/filepath"
	"regexp"
	"strings"
	"testing"

	appsv1 "k8s.io/api/apps/v1"
	autoscalingv2 "k8s.io/api/autoscaling/v2"
	corev1 "k8s.io/api/core/v1"
	policyv1 "k8s.io/api/policy/v1"
	metav1 "k8s.io/apimachinery/pkg/apis/meta/v1"
	utilyaml "k8s.io/apimachinery/pkg/util/yaml"
	"sigs.k8s.io/yaml"
)

type doc struct {
	file string
	kind string
	obj  interface{}
}

func newObject(apiVersion, kind string) (interface{}, error) {
	switch apiVersion + "/" + kind {
	case "v1/PersistentVolumeClaim":
		return &corev1.PersistentVolumeClaim{}, nil
	case "v1/Service":
		return &corev1.Service{}, nil
	case "v1/ConfigMap":
		return &corev1.ConfigMap{}, nil
	case "v1/Secret":
		return &corev1.Secret{}, nil
	case "apps/v1/StatefulSet":
		return &appsv1.StatefulSet{}, nil
	case "apps/v1/Deployment":
		return &appsv1.Deployment{}, nil
	case "autoscaling/v2/HorizontalPodAutoscaler":
		return &autoscalingv2.HorizontalPodAutoscaler{}, nil
	case "policy/v1/PodDisruptionBudget":
		return &policyv1.PodDisruptionBudget{}, nil
	}
	return nil, fmt.Errorf("unexpected apiVersion/kind %s %s", apiVersion, kind)
}

// The manifests: every deploy/kubernetes/*.yaml but kustomization.yaml (the
// kustomize base that lists them; kustomize_test.go checks it).
func manifestFiles(t *testing.T) []string {
	t.Helper()
	all, err := filepath.Glob("../*.yaml")
	if err != nil || len(all) == 0 {
		t.Fatalf("no manifests found: %v", err)
	}
	var files []string
	for _, f := range all {
		if filepath.Base(f) != "kustomization.yaml" {
			files = append(files, f)
		}
	}
	return files
}

func loadAll(t *testing.T) []doc {
	t.Helper()
	var docs []doc
	for _, f := range manifestFiles(t) {
		raw, err := os.ReadFile(f)
		if err != nil {
			t.Fatal(err)
		}
		docs = append(docs, decodeDocs(t, f, raw)...)
	}
	return docs
}

// Every document of one multi-document YAML stream, decoded strictly.
func decodeDocs(t *testing.T, f string, raw []byte) []doc {
	t.Helper()
	var docs []doc
	reader := utilyaml.NewYAMLReader(bufioReader(raw))
	for i := 0; ; i++ {
		chunk, err := reader.Read()
		if err != nil {
			break // io.EOF
		}
		if len(bytes.TrimSpace(stripComments(chunk))) == 0 {
			continue
		}
		// Strict YAML -> JSON (duplicate keys fail), then strict JSON decoding
		// into the typed object (unknown fields fail).
		js, err := yaml.YAMLToJSONStrict(chunk)
		if err != nil {
			t.Errorf("%s document %d: %v", f, i, err)
			continue
		}
		var tm metav1.TypeMeta
		if err := json.Unmarshal(js, &tm); err != nil {
			t.Errorf("%s document %d: %v", f, i, err)
			continue
		}
		obj, err := newObject(tm.APIVersion, tm.Kind)
		if err != nil {
			t.Errorf("%s document %d: %v", f, i, err)
			continue
		}
		dec := json.NewDecoder(bytes.NewReader(js))
		dec.DisallowUnknownFields()
		if err := dec.Decode(obj); err != nil {
			t.Errorf("%s document %d (%s): %v", f, i, tm.Kind, err)
			continue
		}
		docs = append(docs, doc{f, tm.Kind, obj})
	}
	return docs
}

func stripComments(b []byte) []byte {
	var out []byte
	for _, line := range bytes.Split(b, []byte("\n")) {
		if t := bytes.TrimSpace(line); len(t) > 0 && t[0] != '#' {
			out = append(out, line...)
			out = append(out, '\n')
		}
	}
	return out
}

func find[T any](docs []doc, name string) *T {
	for _, d := range docs {
		if o, ok := d.obj.(*T); ok {
			if m, ok := any(o).(metav1.Object); ok && m.GetName() == name {
				return o
			}
		}
	}
	return nil
}

func TestManifestsDecodeStrictly(t *testing.T) {
	docs := loadAll(t)
	kinds := map[string]int{}
	for _, d := range docs {
		kinds[d.kind]++
	}
	for _, k := range []string{"StatefulSet", "Service", "PersistentVolumeClaim", "ConfigMap", "Deployment",
		"HorizontalPodAutoscaler", "PodDisruptionBudget"} {
		if kinds[k] == 0 {
			t.Errorf("no %s among the manifests (found %v)", k, kinds)
		}
	}
}

func TestPhotonmapdStatefulSet(t *testing.T) {
	docs := loadAll(t)
	ss := find[appsv1.StatefulSet](docs, "photonmapd")
	if ss == nil {
		t.Fatal("no StatefulSet photonmapd")
	}
	spec := ss.Spec.Template.Spec
	if len(spec.Containers) != 1 {
		t.Fatalf("want one container, got %d", len(spec.Containers))
	}
	c := spec.Containers[0]
	for name, p := range map[string]*corev1.Probe{"readiness": c.ReadinessProbe, "liveness": c.LivenessProbe} {
		if p == nil || p.HTTPGet == nil || p.HTTPGet.Path != "/healthz" {
			t.Errorf("%s probe is not an HTTP GET of /healthz", name)
		}
	}
	if c.Lifecycle == nil || c.Lifecycle.PreStop == nil {
		t.Error("no preStop hook")
	}
	drain := flagSeconds(c.Args, "--drain-seconds")
	if drain <= 0 {
		t.Error("photonmapd runs without --drain-seconds")
	}
	grace := int64(30)
	if spec.TerminationGracePeriodSeconds != nil {
		grace = *spec.TerminationGracePeriodSeconds
	}
	if float64(grace) < drain+5 {
		t.Errorf("terminationGracePeriodSeconds %d does not cover the preStop pause + a %.0f s drain", grace, drain)
	}
	if !hasArg(c.Args, "--host=0.0.0.0") || !hasArg(c.Args, "--no-build-on-upload") {
		t.Errorf("args %v: want --host=0.0.0.0 and --no-build-on-upload", c.Args)
	}
	mem := c.Resources.Requests.Memory()
	lim := c.Resources.Limits.Memory()
	if mem.IsZero() || lim.IsZero() || lim.Cmp(*mem) < 0 {
		t.Errorf("memory request %v / limit %v", mem, lim)
	}
	cache := flagBytes(c.Args, "--cache-bytes")
	if cache <= 0 || float64(cache) > float64(mem.Value()) {
		t.Errorf("--cache-bytes %d must be positive and within the memory request %v", cache, mem)
	}
	shared := false
	for _, v := range spec.Volumes {
		if v.PersistentVolumeClaim != nil {
			pvc := find[corev1.PersistentVolumeClaim](docs, v.PersistentVolumeClaim.ClaimName)
			if pvc == nil {
				t.Errorf("volume %s names a claim that is not in the manifests", v.Name)
				continue
			}
			for _, m := range pvc.Spec.AccessModes {
				shared = shared || m == corev1.ReadWriteMany
			}
		}
	}
	if !shared {
		t.Error("the data volume is not a ReadWriteMany claim")
	}
	if len(ss.Spec.VolumeClaimTemplates) != 0 {
		t.Error("volumeClaimTemplates give each replica its own store; the store must be shared")
	}
	// /metrics needs the operator's token: photonmapd reads it from the
	// mounted Secret, and the scrape job sends the same Secret's token.
	tokenFile := flagValue(c.Args, "--metrics-token-file")
	if tokenFile == "" {
		t.Error("photonmapd runs without --metrics-token-file: /metrics would be refused to the scrape")
	}
	mounted := ""
	for _, m := range c.VolumeMounts {
		if tokenFile != "" && strings.HasPrefix(tokenFile, m.MountPath+"/") {
			mounted = m.Name
		}
	}
	secretName := ""
	for _, v := range spec.Volumes {
		if v.Name == mounted && v.Secret != nil {
			secretName = v.Secret.SecretName
		}
	}
	if secretName == "" || find[corev1.Secret](docs, secretName) == nil {
		t.Errorf("--metrics-token-file %q is not in a mounted Secret of the manifests", tokenFile)
	}
	scrape := find[corev1.ConfigMap](docs, "photonmapd-scrape")
	if scrape == nil || !strings.Contains(scrape.Data["photonmapd-scrape.yaml"], "credentials_file: /etc/prometheus/secrets/"+secretName+"/") {
		t.Errorf("no scrape job sending the token of Secret %q", secretName)
	}
	svc := find[corev1.Service](docs, ss.Spec.ServiceName)
	if svc == nil || svc.Spec.ClusterIP != "None" {
		t.Errorf("serviceName %q is not a headless Service in the manifests", ss.Spec.ServiceName)
	}
}

func TestAutoscalerAndDisruptionBudget(t *testing.T) {
	docs := loadAll(t)
	hpa := find[autoscalingv2.HorizontalPodAutoscaler](docs, "photonmapd")
	if hpa == nil {
		t.Fatal("no HPA photonmapd")
	}
	if hpa.Spec.ScaleTargetRef.Kind != "StatefulSet" || hpa.Spec.ScaleTargetRef.Name != "photonmapd" {
		t.Errorf("HPA targets %v", hpa.Spec.ScaleTargetRef)
	}
	found := false
	for _, m := range hpa.Spec.Metrics {
		found = found || (m.Pods != nil && m.Pods.Metric.Name == "photonmap_queued_work_seconds")
	}
	if !found {
		t.Error("HPA does not scale on photonmap_queued_work_seconds (predicted work, not queue length)")
	}
	pdb := find[policyv1.PodDisruptionBudget](docs, "photonmapd")
	if pdb == nil || pdb.Spec.Selector == nil || pdb.Spec.Selector.MatchLabels["app.kubernetes.io/name"] != "photonmapd" {
		t.Error("no PodDisruptionBudget selecting the photonmapd pods")
	}
	// The router has one server slot per possible replica.
	cm := find[corev1.ConfigMap](docs, "photonmap-router")
	if cm == nil {
		t.Fatal("no ConfigMap photonmap-router")
	}
	slots := len(regexp.MustCompile(`(?m)^\s*server pm\d+ photonmapd-\d+\.`).FindAllString(cm.Data["haproxy.cfg"], -1))
	if int32(slots) < hpa.Spec.MaxReplicas {
		t.Errorf("router has %d server slots, HPA maxReplicas is %d", slots, hpa.Spec.MaxReplicas)
	}
}

// The routing directives of deploy/haproxy/haproxy.cfg (the file the loopback
// tests run) appear unchanged in the router's ConfigMap.
func TestRouterConfigMatchesDeployHaproxy(t *testing.T) {
	docs := loadAll(t)
	cm := find[corev1.ConfigMap](docs, "photonmap-router")
	if cm == nil {
		t.Fatal("no ConfigMap photonmap-router")
	}
	k8s := cm.Data["haproxy.cfg"]
	base, err := os.ReadFile("../../haproxy/haproxy.cfg")
	if err != nil {
		t.Fatal(err)
	}
	for _, line := range strings.Split(string(base), "\n") {
		l := strings.TrimSpace(line)
		if l == "" || strings.HasPrefix(l, "#") || strings.HasPrefix(l, "server ") {
			continue
		}
		if !strings.Contains(k8s, line) {
			t.Errorf("router.yaml's haproxy.cfg lacks %q", l)
		}
	}
	deploy := find[appsv1.Deployment](docs, "photonmap-router")
	if deploy == nil {
		t.Fatal("no Deployment photonmap-router")
	}
	haproxy, err := exec.LookPath("haproxy")
	if err != nil {
		t.Log("haproxy not installed: `haproxy -c` of the router configuration skipped")
		return
	}
	dir := t.TempDir()
	cfg := filepath.Join(dir, "haproxy.cfg")
	if err := os.WriteFile(cfg, []byte(k8s), 0o644); err != nil {
		t.Fatal(err)
	}
	cmd := exec.Command(haproxy, "-c", "-f", cfg)
	cmd.Env = append(os.Environ(), "PM_HAPROXY_BIND=127.0.0.1:18099", "PM_HAPROXY_SOCKET="+filepath.Join(dir, "s"),
		"POD_NAMESPACE=default")
	if out, err := cmd.CombinedOutput(); err != nil {
		t.Errorf("haproxy -c on the router configuration: %v\n%s", err, out)
	}
}

func hasArg(args []string, want string) bool {
	for _, a := range args {
		if a == want {
			return true
		}
	}
	return false
}

func flagValue(args []string, flag string) string {
	for _, a := range args {
		if strings.HasPrefix(a, flag+"=") {
			return strings.TrimPrefix(a, flag+"=")
		}
	}
	return ""
}

func flagSeconds(args []string, flag string) float64 {
	var v float64
	fmt.Sscanf(flagValue(args, flag), "%g", &v)
	return v
}

func flagBytes(args []string, flag string) int64 {
	v := flagValue(args, flag)
	mult := int64(1)
	switch {
	case strings.HasSuffix(v, "K"):
		mult, v = 1<<10, strings.TrimSuffix(v, "K")
	case strings.HasSuffix(v, "M"):
		mult, v = 1<<20, strings.TrimSuffix(v, "M")
	case strings.HasSuffix(v, "G"):
		mult, v = 1<<30, strings.TrimSuffix(v, "G")
	}
	var n int64
	fmt.Sscanf(v, "%d", &n)
	return n * mult
}
