# The files of a results directory, each written and read back in one place (DESIGN.md:
# results/): the directory as the run loop writes it (ResultsDir), checkpoint.textproto's file
# format, best.json (BestRecord), evaluations.csv (EvaluationsCsv), history.csv and pareto.csv.
# Below the run loop; above common/, the simulator (its episode status) and the checkpoint's
# protobuf schema.
add_library(dptune_results STATIC
  results_dir.cpp checkpoint_file.cpp best_record.cpp evaluations_csv.cpp history_csv.cpp
  pareto_csv.cpp)
target_include_directories(dptune_results PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_results
  PUBLIC dptune::common dptune::sim dptune::checkpoint_proto nlohmann_json::nlohmann_json
  PRIVATE dptune_warnings)
add_library(dptune::results ALIAS dptune_results)
dptune_fuzz_instrument(dptune_results)  # checkpoint_fuzz (the seal and the text parser)
