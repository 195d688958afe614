# The results report: chart writer, CSV reader, progress line (unit tests); report.html from real
# runs and simulations (the dptune binary); a headless Chromium loading it (label "browser").
dptune_add_test(report_svg_chart_test SOURCES svg_chart_test.cpp xml_dom.cpp
  LIBS dptune::report GTest::gmock)
dptune_add_test(report_csv_table_test SOURCES csv_table_test.cpp LIBS dptune::report GTest::gmock)
dptune_add_test(report_progress_test SOURCES progress_test.cpp LIBS dptune::report GTest::gmock)

dptune_add_test(report_run_report_test
  SOURCES run_report_test.cpp report_reader.cpp xml_dom.cpp ../app/cli_runner.cpp
  LIBS dptune::report nlohmann_json::nlohmann_json GTest::gmock LABELS cli)
target_compile_definitions(report_run_report_test PRIVATE DPTUNE_BIN="$<TARGET_FILE:dptune>"
  DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(report_run_report_test dptune)

find_package(ZLIB REQUIRED)
dptune_add_test(report_browser_test
  SOURCES browser_test.cpp png_image.cpp report_reader.cpp xml_dom.cpp ../app/cli_runner.cpp
  LIBS nlohmann_json::nlohmann_json ZLIB::ZLIB GTest::gmock
  LABELS browser)
target_compile_definitions(report_browser_test PRIVATE DPTUNE_BIN="$<TARGET_FILE:dptune>"
  DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(report_browser_test dptune)
