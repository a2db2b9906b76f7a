# (tests added with their sources)
