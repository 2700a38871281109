find_package(benchmark REQUIRED)
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE blot_npr blot_render blot_sketch blot_blobtree blot_polygonize OpenVDB::openvdb blot_warnings benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE BLOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# Writes scenes/blob64.json (the 64-blob shape as a scene, for timing `blot mesh`).
add_executable(make_blob64_scene make_blob64_scene.cpp)
target_link_libraries(make_blob64_scene PRIVATE blot_blobtree blot_warnings)
