// modules are added per area
