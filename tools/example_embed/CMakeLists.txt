# A robot program embedding Dome's grasp detector, built against an installed Dome:
#   cmake --install build --prefix /opt/dome
#   cmake -S tools/example_embed -B /tmp/embed -DCMAKE_PREFIX_PATH=/opt/dome
#   cmake --build /tmp/embed && /tmp/embed/example_embed [cloud.pcd]
# (LD_LIBRARY_PATH=/opt/dome/lib if the prefix is not a system library folder.)
cmake_minimum_required(VERSION 3.22)
project(dome_example_embed C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(Dome REQUIRED)
add_executable(example_embed main.cpp)
target_link_libraries(example_embed PRIVATE Dome::dome)
