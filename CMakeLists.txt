cmake_minimum_required(VERSION 3.20)
project(blot VERSION 0.1.0 LANGUAGES CXX)

# Options carry the project prefix; none edits the global CMAKE_CXX_FLAGS.
option(BLOT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(BLOT_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(BLOT_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(BLOT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(BLOT_NATIVE "Optimise for this machine's CPU (-march=native); off by default" OFF)
option(BLOT_WERROR "Treat warnings as errors" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# ccache, where installed, makes rebuilds (and the sanitizer and fuzz trees) cheaper.
find_program(BLOT_CCACHE ccache)
if(BLOT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${BLOT_CCACHE})
endif()

# Flags live in INTERFACE targets that every project target links.
add_library(blot_warnings INTERFACE)
target_compile_options(blot_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${BLOT_WERROR}>:-Werror>
  # GCC 12 reports false -Wrestrict positives inside std::string's operator+ at -O3 (GCC PR 105329).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

add_library(blot_options INTERFACE)
if(BLOT_SANITIZE)
  target_compile_options(blot_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(blot_options INTERFACE -fsanitize=address,undefined)
endif()
if(BLOT_BUILD_FUZZ)
  # Coverage instrumentation for libFuzzer in every library the fuzz targets link.
  target_compile_options(blot_options INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(BLOT_NATIVE)
  target_compile_options(blot_options INTERFACE -march=native)
endif()

# Position-independent code everywhere: the Python extension module links the static
# libraries. No semantic interposition, so GCC still inlines and clones across functions.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options($<$<CXX_COMPILER_ID:GNU,Clang>:-fno-semantic-interposition>)

find_package(Threads REQUIRED)
find_package(TBB REQUIRED)

function(blot_module name)
  # One library target per folder; public headers in <folder>/include/blot/<folder>/.
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(blot_${name} STATIC ${srcs})
  add_library(blot::${name} ALIAS blot_${name})
  target_include_directories(blot_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(blot_${name} PRIVATE blot_warnings PUBLIC blot_options)
endfunction()

function(blot_interface_module name)
  # A module that a later issue fills: the target exists so the layout and the dependency
  # direction hold from the start.
  add_library(blot_${name} INTERFACE)
  add_library(blot::${name} ALIAS blot_${name})
  target_include_directories(blot_${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
endfunction()

# Dependencies run one way: blobtree <- view <- sketch; blobtree <- polygonize; view, polygonize
# <- render <- npr <- python <- app (view: cameras, rays and what is under the pen).
add_subdirectory(blobtree)
add_subdirectory(view)
add_subdirectory(sketch)
add_subdirectory(polygonize)
add_subdirectory(render)
add_subdirectory(npr)
add_subdirectory(python)
add_subdirectory(app)

if(BLOT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BLOT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(BLOT_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
