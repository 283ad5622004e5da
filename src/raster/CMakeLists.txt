pelt_module(raster pelt_geometry)
