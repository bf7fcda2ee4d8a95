from garmentkit.cli.app import main

main()
