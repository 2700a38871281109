blot_module(blobtree)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Eigen (the variational curve's linear solve) stays out of the public headers: a private
# dependency of the sources.
target_link_libraries(blot_blobtree PUBLIC TBB::tbb Threads::Threads PRIVATE Eigen3::Eigen)
# The batch kernels clamp with compares; without -fno-trapping-math GCC will not if-convert
# (and so not vectorise) them. It changes no results, only floating-point exception flags.
# -ffp-contract=off: the kernels built for AVX2 and AVX-512 (isa.h) must not fuse a multiply
# and an add in one place and not in another (a vector loop and its scalar remainder), or a
# point's value would depend on its place in the batch.
set_source_files_properties(src/program.cpp src/planar_batch.cpp src/template2d.cpp src/curve2d.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-trapping-math;-ffp-contract=off")
