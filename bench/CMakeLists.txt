find_package(benchmark REQUIRED)
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE blot_npr blot_render blot_sketch blot_blobtree blot_polygonize OpenVDB::openvdb blot_warnings benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE BLOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# The VDB export lives in blot_vdb (polygonize/CMakeLists.txt).
target_link_libraries(bench_vdb PRIVATE blot_vdb)

# bench_app's orbit frame: the modeler's GL mesh view and camera (app/src/gui) in an
# OpenGL context from EGL without a display (Mesa's surfaceless platform), when EGL is there.
# (The one place outside app/ that compiles app sources: a benchmark of the app's own frame
# code; no library depends on it, so the one-way module layering is kept.)
find_package(OpenGL COMPONENTS OpenGL EGL)
if(OpenGL_OpenGL_FOUND AND OpenGL_EGL_FOUND)
  target_sources(bench_app PRIVATE ${PROJECT_SOURCE_DIR}/app/src/gui/mesh_view.cpp ${PROJECT_SOURCE_DIR}/app/src/gui/brick_buffers.cpp ${PROJECT_SOURCE_DIR}/app/src/gui/view_camera.cpp)
  target_include_directories(bench_app PRIVATE ${PROJECT_SOURCE_DIR}/app/src/gui)
  target_link_libraries(bench_app PRIVATE OpenGL::OpenGL OpenGL::EGL)
  target_compile_definitions(bench_app PRIVATE BLOT_BENCH_EGL)
endif()

# Writes scenes/blob64.json (the 64-blob shape as a scene, for timing `blot mesh`).
add_executable(make_blob64_scene make_blob64_scene.cpp)
target_link_libraries(make_blob64_scene PRIVATE blot_blobtree blot_warnings)

# Writes the 40 spheres sketched and skeletal (for timing `blot mesh` on both).
add_executable(make_sketch40_scenes make_sketch40_scenes.cpp)
target_link_libraries(make_sketch40_scenes PRIVATE blot_blobtree blot_warnings)

# bench_patch times the patch's field object (blobtree/src/patch_primitive.h) on its own.
target_include_directories(bench_patch PRIVATE ${PROJECT_SOURCE_DIR}/blobtree/src)
