# The Python interface (issue 8): the `blot` module (pybind11) as an extension module for
# Debian's python3, and the same module embedded in the blot executable, which runs .py scene
# scripts. Debian's interpreter is used even when another python3 comes first on PATH
# (pyenv): the extension is built for its ABI and NumPy comes from python3-numpy.
if(EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

# The module's definition (shared by the extension and the embedded interpreter).
add_library(blot_pymodule STATIC src/module.cpp src/convert.cpp)
target_include_directories(blot_pymodule PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(blot_pymodule PUBLIC blot_npr blot_sketch blot_polygonize blot_blobtree pybind11::headers Python::Module
  PRIVATE blot_warnings blot_options)
set_target_properties(blot_pymodule PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Scene scripts in an embedded interpreter (linked into the blot executable and the tests).
add_library(blot_script STATIC src/script.cpp)
target_include_directories(blot_script PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(blot_script PUBLIC blot_blobtree PRIVATE blot_pymodule pybind11::embed blot_warnings blot_options)

# The extension module: build/python/blot.cpython-*.so, with its stub beside it.
pybind11_add_module(blot_python_ext MODULE NO_EXTRAS src/extension.cpp)
set_target_properties(blot_python_ext PROPERTIES OUTPUT_NAME blot LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(blot_python_ext PRIVATE blot_pymodule blot_warnings blot_options)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/blot.pyi ${CMAKE_CURRENT_BINARY_DIR}/blot.pyi COPYONLY)
set(BLOT_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)
set(BLOT_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
