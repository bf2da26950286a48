add_subdirectory(vklabel)
