# One file per effect (effects/effect.h): a new effect's file is picked up without editing this list.
file(GLOB AGGLOFIT_EFFECT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/effects/*.cpp)
add_library(agglofit_protocol
  ${AGGLOFIT_EFFECT_SOURCES}
  src/stage_settings.cpp
  src/fittable_settings.cpp
  src/bonded_stage.cpp
  src/scenario.cpp
  src/scenario_file.cpp
  src/tablet_measures.cpp
  src/die_stages.cpp
  src/tablet_stages.cpp
  src/protocol.cpp
  src/seated_states.cpp
)
add_library(agglofit::protocol ALIAS agglofit_protocol)
target_include_directories(agglofit_protocol PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
set_target_properties(agglofit_protocol PROPERTIES EXPORT_NAME protocol)
target_link_libraries(agglofit_protocol PUBLIC agglofit::engine)
