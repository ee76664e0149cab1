# masa metrics / masa eval: the metric library (PESQ goes through an external backend at run time).
target_link_libraries(masa_cli PUBLIC masa::metrics)
