# Field cache, marching cubes, incremental re-meshing, mesh and VDB export.
blot_module(polygonize)
target_link_libraries(blot_polygonize PUBLIC blot_blobtree TBB::tbb)

# The VDB export is a library of its own, blot_vdb: linking OpenVDB costs every process that
# loads it about 60 ms of dynamic loading (57 k of blot's 63 k symbol bindings), so only the
# blot-vdb helper program (app/), the VDB test and benchmark link it; the blot executable runs
# blot-vdb for `blot vdb`. Same folder and header (vdb_export.h): it is this module's code.
get_target_property(_blot_polygonize_srcs blot_polygonize SOURCES)
list(FILTER _blot_polygonize_srcs EXCLUDE REGEX "/vdb_export\\.cpp$")
set_target_properties(blot_polygonize PROPERTIES SOURCES "${_blot_polygonize_srcs}")
add_library(blot_vdb STATIC src/vdb_export.cpp)
add_library(blot::vdb ALIAS blot_vdb)
target_include_directories(blot_vdb PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(blot_vdb PUBLIC blot_polygonize PRIVATE blot_warnings)

# OpenVDB 10 (Debian's libopenvdb-dev) for the VDB export. Its find module ships beside the
# library; it also needs Boost iostreams. OpenVDB stays a private dependency: no public header
# of this module includes it, only src/vdb_export.cpp (and the VDB test and benchmark).
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
# The test and benchmark folders include OpenVDB headers and link the library through
# blot_vdb, so its imported targets must be visible outside this folder.
foreach(t OpenVDB::openvdb Boost::iostreams Boost::headers Boost::boost Imath::Imath IlmBase::Half
    Blosc::blosc ZLIB::ZLIB)
  if(TARGET ${t})
    # Only targets created here can be promoted; one found in a parent folder is visible anyway.
    get_target_property(_blot_dir ${t} SOURCE_DIR)
    if(_blot_dir STREQUAL CMAKE_CURRENT_SOURCE_DIR)
      set_target_properties(${t} PROPERTIES IMPORTED_GLOBAL TRUE)
    endif()
  endif()
endforeach()
# Its headers are third-party code: include them as system headers so that our warning flags
# (and -Werror) do not apply to them.
get_target_property(_blot_vdb_inc OpenVDB::openvdb INTERFACE_INCLUDE_DIRECTORIES)
set_target_properties(OpenVDB::openvdb PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_blot_vdb_inc}")
target_link_libraries(blot_vdb PRIVATE OpenVDB::openvdb)
# The version recorded in the VDB files' "blot_version" metadata.
set_source_files_properties(src/vdb_export.cpp PROPERTIES
  COMPILE_DEFINITIONS "BLOT_VERSION_STRING=\"${PROJECT_VERSION}\"")
