add_subdirectory(sim)

# Episode + metrics + outputs, shared by `simulate`, the local evaluator and the worker node.
add_library(dptune_episode STATIC episode_summary.cpp candidate.cpp episode_pool.cpp)
target_include_directories(dptune_episode PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_episode
  PUBLIC dptune::sim dptune::config nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE dptune_warnings)
add_library(dptune::episode ALIAS dptune_episode)

# The DDS worker node.
if(DPTUNE_WITH_DDS)
  add_subdirectory(node)
endif()
