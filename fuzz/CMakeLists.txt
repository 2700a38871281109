# libFuzzer targets (clang only): configure with CMAKE_CXX_COMPILER=clang++ -DBLOT_BUILD_FUZZ=ON.
add_executable(fuzz_scene_loader fuzz_scene_loader.cpp)
target_link_libraries(fuzz_scene_loader PRIVATE blot_blobtree blot_warnings)
target_compile_options(fuzz_scene_loader PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_scene_loader PRIVATE -fsanitize=fuzzer)
