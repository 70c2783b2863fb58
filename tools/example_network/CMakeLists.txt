# A separate project that uses an installed Dome:
#   cmake --install build --prefix /opt/dome
#   cmake -S tools/example_network -B /tmp/ex -DCMAKE_PREFIX_PATH=/opt/dome && cmake --build /tmp/ex
cmake_minimum_required(VERSION 3.22)
project(dome_example_network C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(Dome REQUIRED)
add_executable(example_network main.cpp)
target_link_libraries(example_network PRIVATE Dome::dome)
