# masa report reads truth and scores θ_corr with libs/metrics.
target_link_libraries(masa_cli PUBLIC masa::metrics)
