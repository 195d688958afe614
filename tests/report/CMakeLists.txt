# The results report: chart writer, CSV reader (unit tests); report.html from real
# runs and simulations (the dptune binary); a headless Chromium loading it (label "browser").
# The report tests' readers of the files the report writes (an XML DOM, report.html's parts).
add_library(dptune_report_test_support STATIC xml_dom.cpp report_reader.cpp)
target_link_libraries(dptune_report_test_support PUBLIC dptune_test_support
  PRIVATE dptune_warnings)

dptune_add_test(report_svg_chart_test SOURCES svg_chart_test.cpp
  LIBS dptune::report dptune_report_test_support GTest::gmock)
dptune_add_test(report_csv_table_test SOURCES csv_table_test.cpp LIBS dptune::report GTest::gmock)

dptune_add_test(report_run_report_test
  SOURCES run_report_test.cpp
  LIBS dptune::report dptune_report_test_support nlohmann_json::nlohmann_json GTest::gmock LABELS cli RUNS_DPTUNE)

find_package(ZLIB REQUIRED)
dptune_add_test(report_browser_test
  SOURCES browser_test.cpp png_image.cpp
  LIBS dptune_report_test_support nlohmann_json::nlohmann_json ZLIB::ZLIB GTest::gmock
  LABELS browser RUNS_DPTUNE)
