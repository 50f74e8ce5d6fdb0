# shellik-demo: for now a console player that runs the solver on the project's
# own content and prints what it did (the windowed player follows, issue 4).
add_executable(shellik-demo shellik_demo.cpp)
target_link_libraries(shellik-demo PRIVATE shellik::runtime shellik::content shellik_warnings)
