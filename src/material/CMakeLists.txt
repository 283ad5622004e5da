pelt_module(material pelt_strands)
