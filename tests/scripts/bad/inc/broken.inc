bogus command here
