pelt_module(sampling pelt_geometry)
