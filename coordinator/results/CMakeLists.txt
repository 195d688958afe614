# The files of a results directory, each written and read back in one place (DESIGN.md:
# results/): best.json (BestRecord), evaluations.csv (EvaluationsCsv) and pareto.csv so far.
# Below the run loop; above common/ and the simulator (its episode status).
add_library(dptune_results STATIC best_record.cpp evaluations_csv.cpp pareto_csv.cpp)
target_include_directories(dptune_results PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_results
  PUBLIC dptune::common dptune::sim nlohmann_json::nlohmann_json
  PRIVATE dptune_warnings)
add_library(dptune::results ALIAS dptune_results)
