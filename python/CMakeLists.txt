# The Python module: `PYTHONPATH=build/python python3 -c 'import dptune'` (docs/python.md).
# build/python/dptune/ holds the package (__init__.py, copied from here) and the compiled
# extension _dptune, which links the same libraries as the dptune command.
pybind11_add_module(dptune_python MODULE NO_EXTRAS module.cpp)
set_target_properties(dptune_python PROPERTIES
  OUTPUT_NAME _dptune
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/dptune)
target_link_libraries(dptune_python PRIVATE dptune::coordinator dptune::report dptune::episode
  dptune::config dptune_warnings)
target_include_directories(dptune_python PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(dptune_python PRIVATE DPTUNE_VERSION="${PROJECT_VERSION}")
# The package's Python half, copied at every build (a configure-time copy would go stale).
add_custom_command(TARGET dptune_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/dptune/__init__.py
    ${CMAKE_BINARY_DIR}/python/dptune/__init__.py)
