# The physics: vessel model, controllers, disturbances, integrators, cost, metrics, RunEpisode.
# No DDS, no protobuf, no logging in here.
add_library(dptune_sim STATIC controller.cpp disturbance.cpp episode.cpp metrics.cpp gains.cpp
            episode_thrusters.cpp sea_state.cpp constraints.cpp)
target_include_directories(dptune_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_sim PUBLIC Eigen3::Eigen PRIVATE dptune_warnings)
target_compile_features(dptune_sim PUBLIC cxx_std_20)
add_library(dptune::sim ALIAS dptune_sim)
