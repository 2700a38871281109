find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per test file; CTest runs each test case on its own.
function(blot_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE blot_npr blot_render blot_polygonize blot_sketch blot_blobtree blot_warnings GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/blobtree/src ${PROJECT_SOURCE_DIR}/polygonize/src)
  target_compile_definitions(${name} PRIVATE BLOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

file(GLOB test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${test_srcs})
  get_filename_component(name ${src} NAME_WE)
  blot_test(${name})
endforeach()

# The VDB export is the one test of OpenVDB (blot_vdb; the blot executable runs blot-vdb).
target_link_libraries(test_vdb_export PRIVATE blot_vdb OpenVDB::openvdb)

# The modeler's document (its sketcher across window sizes), tested without a window.
target_sources(test_document PRIVATE ${PROJECT_SOURCE_DIR}/app/src/gui/document.cpp)
target_include_directories(test_document PRIVATE ${PROJECT_SOURCE_DIR}/app/src/gui)

# The modeler's recovery files, tested without a window on the app's source.
target_sources(test_recovery PRIVATE ${PROJECT_SOURCE_DIR}/app/src/gui/recovery.cpp)
target_include_directories(test_recovery PRIVATE ${PROJECT_SOURCE_DIR}/app/src/gui)

# Scene scripts run in the embedded interpreter; the modeler's script jobs, without a window.
target_link_libraries(test_python PRIVATE blot_script)
target_sources(test_script_job PRIVATE ${PROJECT_SOURCE_DIR}/app/src/gui/script_job.cpp)
target_include_directories(test_script_job PRIVATE ${PROJECT_SOURCE_DIR}/app/src/gui)
target_link_libraries(test_script_job PRIVATE blot_script)

# The Python module in Debian's python3 (not under the sanitizers: the extension would need the
# sanitizer runtime preloaded into an uninstrumented interpreter).
if(NOT BLOT_SANITIZE)
  add_test(NAME python_module COMMAND ${BLOT_PYTHON_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/python -v)
  set_tests_properties(python_module PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${BLOT_PYTHON_DIR};BLOT=$<TARGET_FILE:blot>;BLOT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

# The CLI, end to end (exit codes and messages), driven by a shell script.
add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:blot> ${PROJECT_SOURCE_DIR})
# Outputs that never destroy what they replace (failed writes, empty results, own inputs).
add_test(NAME cli_outputs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/outputs_test.sh $<TARGET_FILE:blot> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_outputs PROPERTIES TIMEOUT 300)

# The interactive modeler end to end under Xvfb (tests/app_test.sh): stroke-file and session
# replays, the recovery file after a kill, the headless fallback and bad inputs.
foreach(case strokes relief session edit operators holes script script_run draw record recovery windows stream replay_ends headless errors)
  add_test(NAME app_${case} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/app_test.sh $<TARGET_FILE:blot> ${PROJECT_SOURCE_DIR} ${case})
  set_tests_properties(app_${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
endforeach()

# The modeler's per-brick GPU buffers, without GL, on the app's source.
target_sources(test_brick_buffers PRIVATE ${PROJECT_SOURCE_DIR}/app/src/gui/brick_buffers.cpp)
target_include_directories(test_brick_buffers PRIVATE ${PROJECT_SOURCE_DIR}/app/src/gui)
