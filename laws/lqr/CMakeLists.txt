# lqr.so (work in progress: the design library lqr-design and the law lqr).
