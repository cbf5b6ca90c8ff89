add_subdirectory(cito)
add_subdirectory(solve)
add_subdirectory(worker)
