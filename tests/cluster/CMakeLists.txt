# Clusters, containers and security (docs/cluster.md): DDS Security with a make-pki PKI (labels
# security and dds), three "hosts" in network namespaces (label netns), the docker/k8s files
# (label docker), the image built and the compose deployment run (label containers).
function(dptune_cluster_test name label)
  dptune_add_test(cluster_${name}_test SOURCES ${name}_test.cpp
    LIBS dptune::dds_messages nlohmann_json::nlohmann_json LABELS ${label} RUNS_DPTUNE)
endfunction()

dptune_cluster_test(security "security;dds")
dptune_cluster_test(netns netns)
dptune_cluster_test(docker docker)

# The image and the compose deployment for real (label containers, docs/cluster.md): builds the
# image from this checkout and runs scripts/containers' end-to-end checks. RUN_SERIAL: the image
# build takes both cores, which the DDS tests' timing must not share.
add_test(NAME containers COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/containers_test.sh)
set_tests_properties(containers PROPERTIES LABELS containers RUN_SERIAL TRUE TIMEOUT 1800
  SKIP_RETURN_CODE 77)
