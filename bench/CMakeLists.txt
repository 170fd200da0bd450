# Each bench/bench_<topic>.cpp is one benchmark executable (Release builds; prints a table and one JSON line).
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE dishload fcl ccd)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE DISHLOAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  dishload_set_warnings(${name})
endforeach()
# The matching benchmark runs PCL's scaled ICP as its baseline.
target_link_libraries(bench_match_sensors PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES}
                      ${PCL_SEARCH_LIBRARIES} ${PCL_REGISTRATION_LIBRARIES})
