# Human-assisted object alignment (docs/alignment.md): scene clouds, table plane, landmark fit,
# crop, robust point-to-plane ICP, 1-click global search. CPU only.

add_library(vklabel_align STATIC
  point_index.cpp
  pick.cpp
  cloud.cpp
  model.cpp
  icp.cpp
  quality.cpp
  crop.cpp
  table.cpp
  landmarks.cpp
  rotations.cpp
  refine.cpp
  one_click.cpp
  views.cpp
  mesh_to_points.cpp
  scene_objects.cpp
)
target_link_libraries(vklabel_align
  PUBLIC vklabel::types vklabel::scene
  PRIVATE vklabel::warnings nanoflann::nanoflann vklabel::mesh vklabel::eval vklabel::io vklabel::util)
add_library(vklabel::align ALIAS vklabel_align)
