from vibrobed.cli import main

main()
