# libFuzzer targets (clang only): configure with CMAKE_CXX_COMPILER=clang++ -DBLOT_BUILD_FUZZ=ON.
add_executable(fuzz_scene_loader fuzz_scene_loader.cpp)
target_link_libraries(fuzz_scene_loader PRIVATE blot_npr blot_blobtree blot_warnings)
target_compile_options(fuzz_scene_loader PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_scene_loader PRIVATE -fsanitize=fuzzer)

add_executable(fuzz_stroke_file fuzz_stroke_file.cpp)
target_link_libraries(fuzz_stroke_file PRIVATE blot_sketch blot_blobtree blot_warnings)
target_compile_options(fuzz_stroke_file PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_stroke_file PRIVATE -fsanitize=fuzzer)
