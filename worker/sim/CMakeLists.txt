# The physics: vessel model, controllers, disturbances, integrators, cost, metrics, RunEpisode.
# No DDS, no protobuf, no logging in here.
add_library(dptune_sim STATIC controller.cpp disturbance.cpp episode.cpp metrics.cpp gains.cpp
            episode_thrusters.cpp episode_batch.cpp sea_state.cpp constraints.cpp)
target_include_directories(dptune_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_sim PUBLIC Eigen3::Eigen PRIVATE dptune_warnings)
target_compile_features(dptune_sim PUBLIC cxx_std_20)
# No floating-point contraction: an FMA in one width of the episode's lanes and not in another
# would break their bit-for-bit equality (lanes.hpp). (x86-64's baseline has no FMA anyway.)
# -Wno-psabi: the lanes are passed by value between inline functions of this library only, so
# the ABI note GCC gives for vectors wider than the baseline ISA does not apply.
target_compile_options(dptune_sim PRIVATE -ffp-contract=off -Wno-psabi)
add_library(dptune::sim ALIAS dptune_sim)
