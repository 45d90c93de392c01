# tests/plot: the trajectory figure (QPainter, offscreen platform: no display needed).
thermomap_add_test(test_plot_figure SOURCES test_trajectory_figure.cpp DEPS tm_plot)
