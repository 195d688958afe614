# The results report (report.html with inline SVG charts): it reads a results directory and
# depends on no part of the run (the live progress line is the coordinator's); it reads CSV fields
# and numbers as coordinator/results/ writes them.
add_library(dptune_report STATIC svg_chart.cpp csv_table.cpp html_page.cpp run_report.cpp)
target_include_directories(dptune_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_report
  PUBLIC dptune::config dptune::results nlohmann_json::nlohmann_json
  PRIVATE dptune_warnings)
add_library(dptune::report ALIAS dptune_report)
