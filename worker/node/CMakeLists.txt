# The worker node: serves the runs on a DDS domain (RunSpec -> Tasks -> episodes -> Results).
add_library(dptune_worker_node STATIC worker_node.cpp)
target_include_directories(dptune_worker_node PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_worker_node
  PUBLIC dptune::episode dptune::config dptune::dds Threads::Threads
  PRIVATE dptune_warnings)
add_library(dptune::worker_node ALIAS dptune_worker_node)
