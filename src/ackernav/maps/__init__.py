"""maps layer of ackernav (docs/architecture.md): occupancy grids, exact rasterisation, Nav2 map
files, inflation, layered costmaps and SE(2) footprint costs."""

from ackernav.maps.costmap import CostmapOptions, GlobalCostmap, LocalCostmap, costmap_from_grid
from ackernav.maps.footprint_cost import footprint_cost
from ackernav.maps.grid import Costmap2D, GridGeometry, OccupancyGrid
from ackernav.maps.inflation import inflate
from ackernav.maps.mapfile import MapFileError, load_map, save_map
from ackernav.maps.raster import rasterize_world

__all__ = ["Costmap2D", "CostmapOptions", "GlobalCostmap", "GridGeometry", "LocalCostmap",
           "MapFileError", "OccupancyGrid", "costmap_from_grid", "footprint_cost", "inflate",
           "load_map", "rasterize_world", "save_map"]
