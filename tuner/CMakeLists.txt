# terrafis::tuner — NLopt-based tuning of membership functions against labelled sets (issue 4).
