blot_module(blobtree)
target_link_libraries(blot_blobtree PUBLIC TBB::tbb Threads::Threads)
