"""The ground the robots walk and run on: terrain descriptions and their collision geometry."""
