# shaped-pd.so (work in progress: the design library shaped-pd-design and the law shaped-pd).
