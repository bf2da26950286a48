# Batch runs over a manifest's scenes (docs/dataset.md): the stage table, completion markers,
# the scheduler of local workers, child processes, and Slurm job arrays.
add_library(vklabel_batch STATIC
  stages.cpp
  scheduler.cpp
  devices.cpp
  process.cpp
  batch_state.cpp
  batch_job.cpp
  slurm.cpp
)
target_link_libraries(vklabel_batch
  PUBLIC vklabel::types vklabel::dataset
  PRIVATE vklabel::warnings vklabel::io vklabel::util)
add_library(vklabel::batch ALIAS vklabel_batch)
