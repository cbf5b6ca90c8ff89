add_subdirectory(cito)
add_subdirectory(solve)
