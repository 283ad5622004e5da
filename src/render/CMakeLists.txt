pelt_module(render pelt_raster)
