# Clusters, containers and security (docs/cluster.md): DDS Security with a make-pki PKI (labels
# security and dds), three "hosts" in network namespaces (label netns), the docker/k8s files
# (label docker).
function(dptune_cluster_test name label)
  dptune_add_test(cluster_${name}_test SOURCES ${name}_test.cpp
    LIBS dptune::dds_messages nlohmann_json::nlohmann_json LABELS ${label} RUNS_DPTUNE)
endfunction()

dptune_cluster_test(security "security;dds")
dptune_cluster_test(netns netns)
dptune_cluster_test(docker docker)
