l([a,b.
