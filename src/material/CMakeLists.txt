pelt_module(material pelt_io)
