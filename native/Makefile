# Placeholder until the contact model lands.
all:
	@true
clean:
	@true
