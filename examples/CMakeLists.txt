# An embedder's build: find_package(retex) and the target retex::retex.
cmake_minimum_required(VERSION 3.18)
project(retex_example C)
find_package(retex 0.1 REQUIRED)
add_executable(tryon_example tryon.c)
target_link_libraries(tryon_example PRIVATE retex::retex)
