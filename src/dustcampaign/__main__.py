"""`python -m dustcampaign`: the `campaign` command."""

from .cli import main

main(prog_name="campaign")
