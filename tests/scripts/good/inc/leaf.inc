print "inside leaf.inc, depth=${depth}"
