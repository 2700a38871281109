blot_module(blobtree)
target_link_libraries(blot_blobtree PUBLIC TBB::tbb Threads::Threads)
# The batch kernels clamp with compares; without -fno-trapping-math GCC will not if-convert
# (and so not vectorise) them. It changes no results, only floating-point exception flags.
set_source_files_properties(src/program.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")
