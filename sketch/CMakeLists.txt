# Strokes -> filtered contours -> sketch primitives placed in the scene (ALGORITHMS.md §2.1);
# the variational curves and 2D templates the primitives evaluate live in blobtree/.
blot_module(sketch)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Eigen (the patch fit's least squares) stays out of the public headers.
target_link_libraries(blot_sketch PUBLIC blot_view blot_blobtree PRIVATE TBB::tbb Eigen3::Eigen)
