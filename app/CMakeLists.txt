find_package(CLI11 CONFIG QUIET)

# The interactive modeler: GLFW (OpenGL 3.3 core through Mesa's libGL) and Dear ImGui 1.86
# from Debian. libimgui-dev ships the core as a library and the GLFW/OpenGL3 backends only
# as example sources, which are compiled here without the project's warning flags.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(OpenGL REQUIRED COMPONENTS OpenGL)
set(BLOT_IMGUI_BACKENDS /usr/share/doc/libimgui-dev/examples/backends CACHE PATH
    "Folder holding Dear ImGui's imgui_impl_glfw.cpp and imgui_impl_opengl3.cpp")
if(NOT EXISTS ${BLOT_IMGUI_BACKENDS}/imgui_impl_glfw.cpp OR NOT EXISTS ${BLOT_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
  message(FATAL_ERROR "Dear ImGui's backend sources are not in ${BLOT_IMGUI_BACKENDS}: run scripts/install-deps.sh "
                      "(libimgui-dev) or set BLOT_IMGUI_BACKENDS")
endif()
add_library(blot_imgui_backends STATIC ${BLOT_IMGUI_BACKENDS}/imgui_impl_glfw.cpp
                                       ${BLOT_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
target_link_libraries(blot_imgui_backends PUBLIC PkgConfig::IMGUI PkgConfig::GLFW3 OpenGL::GL ${CMAKE_DL_LIBS})
find_path(BLOT_IMGUI_BACKEND_HEADERS imgui_impl_glfw.h PATHS ${IMGUI_INCLUDE_DIRS} PATH_SUFFIXES backends REQUIRED)
target_include_directories(blot_imgui_backends SYSTEM PUBLIC ${IMGUI_INCLUDE_DIRS} ${BLOT_IMGUI_BACKEND_HEADERS})
# Not blot_options: ImGui's bundled OpenGL loader indexes past its declared function-pointer
# array by design (imgui_impl_opengl3_loader.h), which UBSan's bounds check aborts on. These
# third-party files get AddressSanitizer only.
if(BLOT_SANITIZE)
  target_compile_options(blot_imgui_backends PRIVATE -fsanitize=address -fno-omit-frame-pointer)
endif()

file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/gui/*.cpp)
add_executable(blot ${app_srcs})
target_link_libraries(blot PRIVATE blot_script blot_npr blot_sketch blot_polygonize blot_blobtree blot_imgui_backends Threads::Threads
                      blot_warnings blot_options)
if(TARGET CLI11::CLI11)
  target_link_libraries(blot PRIVATE CLI11::CLI11)
endif()

# blot-vdb: `blot vdb`'s OpenVDB export as a program of its own, built beside blot (the same
# folder: blot runs it from its own, /proc/self/exe), so that blot itself does not link
# OpenVDB and starts in a few milliseconds (vdb/blot_vdb.cpp, src/cmd_vdb.cpp).
add_executable(blot-vdb vdb/blot_vdb.cpp src/scene_arg.cpp src/output_checks.cpp)
target_include_directories(blot-vdb PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(blot-vdb PRIVATE blot_script blot_vdb blot_polygonize blot_blobtree Threads::Threads
                      blot_warnings blot_options)
if(TARGET CLI11::CLI11)
  target_link_libraries(blot-vdb PRIVATE CLI11::CLI11)
endif()
# `blot vdb` needs the helper: building blot builds it.
add_dependencies(blot blot-vdb)
install(TARGETS blot blot-vdb RUNTIME DESTINATION bin)
