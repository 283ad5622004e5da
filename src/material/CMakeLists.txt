pelt_module(material pelt_strands)
target_link_libraries(pelt_material PRIVATE PkgConfig::STB)
