# plm_plot: the figures of every tool, drawn once and written as SVG (our own
# writer, so text stays <text>), PDF and PNG (cairo); the HTML helpers of the
# reports; and the provenance every output records.
file(GLOB PLM_PLOT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

add_library(plm_plot ${PLM_PLOT_SOURCES})
target_include_directories(plm_plot PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>)
# Plain library names, not pkg-config's imported target, so the installed
# package of plm_metric (which links this) stays usable from another project.
target_include_directories(plm_plot PRIVATE ${PLM_CAIRO_INCLUDE_DIRS})
target_link_libraries(plm_plot
  PUBLIC plm_stimuli nlohmann_json::nlohmann_json
  PRIVATE plm_version Eigen3::Eigen ${PLM_CAIRO_LIBRARIES})
