# The model library: pure physics, no threads, no I/O (server/model/).
add_subdirectory(model)
# fieldsim-model: the offline command-line tool over the model library.
add_subdirectory(modeltool)
