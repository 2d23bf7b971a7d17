# Deformation sources behind one interface.
warpslice_add_library(models
  SOURCES
    src/analytic_field.cpp
    src/boundary_conditions.cpp
    src/corotational_fem.cpp
    src/deformation_source.cpp
    src/elasticity.cpp
    src/linear_fem.cpp
    src/mass_spring.cpp
    src/material.cpp
    src/probe_contact.cpp
    src/tangent_factorization.cpp
    src/setup_file.cpp
    src/stiffness_assembly.cpp
  PUBLIC warpslice_core
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
