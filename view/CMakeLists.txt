blot_module(view)
target_link_libraries(blot_view PUBLIC blot_blobtree TBB::tbb)
