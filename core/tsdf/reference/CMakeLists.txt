# CPU reference of the TSDF kernels: what the GPU passes compute, for the parity tests. Never
# linked by vklabel_tsdf.
add_library(vklabel_tsdf_reference STATIC tsdf_reference.cpp)
target_link_libraries(vklabel_tsdf_reference PUBLIC vklabel::tsdf PRIVATE vklabel::warnings vklabel::mesh)
add_library(vklabel::tsdf_reference ALIAS vklabel_tsdf_reference)
