# The Python module `ballistic` (pybind11), built into build/python/ (PYTHONPATH=build/python)
# and installed into lib/python3.N/site-packages of the prefix. Debian's interpreter is the one:
# /usr/bin/python3, which sees Debian's python3-* packages.
set(Python3_EXECUTABLE /usr/bin/python3)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(ballistic_python MODULE NO_EXTRAS src/module.cpp)  # NO_EXTRAS: no LTO, a quick build
target_link_libraries(ballistic_python PRIVATE ballistic::experiment ballistic::staircase ballistic::analysis ballistic::stimulus)
target_compile_definitions(ballistic_python PRIVATE BALLISTIC_VERSION="${PROJECT_VERSION}")
set_target_properties(ballistic_python PROPERTIES OUTPUT_NAME ballistic LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
set(BALLISTIC_PYTHON_DIR lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages CACHE STRING
    "Where cmake --install puts the Python module, under the prefix")
install(TARGETS ballistic_python LIBRARY DESTINATION ${BALLISTIC_PYTHON_DIR})
