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

# peer_validate: our side of the peer comparison (bench/peers/run_peers.sh): validates a candidate CSV on one
# thread and writes labels, times and start poses for the MuJoCo / PyBullet runs.
if(TARGET dishload_app_common)
  add_executable(peer_validate ${CMAKE_CURRENT_SOURCE_DIR}/peers/peer_validate.cpp)
  target_link_libraries(peer_validate PRIVATE dishload dishload_app_common)
  target_include_directories(peer_validate PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(peer_validate PRIVATE DISHLOAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  dishload_set_warnings(peer_validate)
endif()
