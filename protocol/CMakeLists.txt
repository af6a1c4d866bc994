add_library(agglofit_protocol
  src/scenario.cpp
  src/tablet_measures.cpp
  src/die_stages.cpp
  src/tablet_stages.cpp
  src/protocol.cpp
)
add_library(agglofit::protocol ALIAS agglofit_protocol)
target_include_directories(agglofit_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(agglofit_protocol PUBLIC agglofit::engine)
