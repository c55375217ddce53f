# The plotting module: figures as valid SVG with real text, PDF and PNG, the
# API's refusal of unlabelled figures, the HTML helpers and provenance.
# (PLM_PYTHON3, PLM_PDFTOPPM and PLM_SVG_TEXT come from plm_test_common.)
file(GLOB PLM_PLOT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
plm_add_test(plot_tests SOURCES ${PLM_PLOT_TESTS} LIBS plm_plot plm_version plm_test_png)
