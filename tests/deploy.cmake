# deploy/kubernetes manifests decoded strictly with the k8s.io API types
# (a Go test; its modules come from the Go module proxy on first run).
# Label deploy.
find_program(PM_GO go)
if(PM_GO)
  add_test(NAME deploy.kubernetes
    COMMAND ${PM_GO} test -count=1 ./...
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/kubernetes/validate)
  set_tests_properties(deploy.kubernetes PROPERTIES LABELS deploy TIMEOUT 600)
else()
  message(STATUS "deploy tests: no go; the Kubernetes manifest check is not registered")
endif()
