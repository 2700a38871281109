# Strokes -> variational curves -> 2D templates (ALGORITHMS.md §2.1-2.2).
blot_module(sketch)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Eigen stays out of the public headers; it is a private, SYSTEM dependency of the sources.
target_link_libraries(blot_sketch PUBLIC blot_blobtree PRIVATE Eigen3::Eigen TBB::tbb)
